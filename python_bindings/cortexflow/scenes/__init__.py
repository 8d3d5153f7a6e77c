"""Built-in scenes. ``channel`` is the default scene of ``cortexflow run``."""
