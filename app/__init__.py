"""Entry points of the takeoff stand: command line, sessions, campaigns, API."""
