"""Sphinx configuration of the cortexflow user guide."""

project = "cortexflow"
author = "the cortexflow developers"
copyright = "2026, the cortexflow developers"
release = "0.1.0"

extensions = ["myst_parser", "sphinx.ext.mathjax"]
myst_enable_extensions = ["dollarmath", "amsmath"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "accuracy_cost_table.md", "lb_benchmark_table.md",
                    "pipe_accuracy_cost_table.md"]
html_theme = "alabaster"
html_static_path = []
