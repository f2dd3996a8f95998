"""What the commands run: P1-P14 and the report's rows, the step grid (dask), the system
in libcosim / Ecos / a container FMU, the linear model. Imports only the layers below
(core, models, control, tuning); only ``validation.__main__`` (the CLI) imports it."""
