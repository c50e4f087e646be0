"""Flight dynamics of the takeoff stand: JSBSim model, environment, pilot automation."""
