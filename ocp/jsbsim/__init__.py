"""Aircraft read from JSBSim XML files: files, properties, functions, tables, mass, aerodynamics,
flight controls, and the model class ``JSBSimAircraft``."""
