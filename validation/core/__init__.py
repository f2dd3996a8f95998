"""The lowest layer: the engine FMU's runner (the one place Pa meets kPa), the progress line,
the plots and the report's records. Imports nothing of ``validation``."""
