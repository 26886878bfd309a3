"""Instruction templates: the file schema, the YAML loader with file:line errors, the library."""

from langbench.templates.schema import Placeholder, Refer, StartConstraint, Template
from langbench.templates.loader import TemplateLibrary, load_library, load_template_file

__all__ = ["Placeholder", "Refer", "StartConstraint", "Template", "TemplateLibrary", "load_library", "load_template_file"]
