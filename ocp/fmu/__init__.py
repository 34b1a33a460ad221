"""FMU export: a model as a standard Functional Mock-up Unit (FMI 2.0 or 3.0, Model Exchange and
Co-Simulation), built from the generated C. See :func:`ocp.fmu.export.export_fmu`."""
