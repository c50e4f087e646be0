"""The browser stand: viser scene and operator panels."""
