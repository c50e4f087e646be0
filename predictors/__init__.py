"""The takeoff prediction method (X_TVV, decision point, runway reserve), truth and statistics."""
