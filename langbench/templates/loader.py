"""Read template YAML files; every error names file:line and the field, never a traceback."""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import yaml
from pydantic import ValidationError

from langbench.errors import TemplateError
from langbench.resources import templates_dir
from langbench.templates.schema import Template


def _line_of(node: yaml.Node, path: tuple[int | str, ...]) -> int:
    """1-based line of the deepest node along `path` that exists in the YAML tree."""
    line = node.start_mark.line + 1
    for key in path:
        if isinstance(node, yaml.MappingNode):
            match = next((v for k, v in node.value if k.value == key), None)
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
            match = node.value[key]
        else:
            match = None
        if match is None:
            break
        node, line = match, match.start_mark.line + 1
    return line


def load_template_file(path: Path) -> list[Template]:
    """The templates of one file: a mapping with a `templates:` list."""
    try:
        text = path.read_text(encoding="utf-8")
    except (FileNotFoundError, IsADirectoryError, UnicodeDecodeError) as exc:
        raise TemplateError(f"cannot read template file ({type(exc).__name__})", path) from None
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark else 1
        problem = getattr(exc, "problem", None) or "not valid YAML"
        raise TemplateError(f"YAML: {problem}", f"{path}:{line}") from None
    if not isinstance(data, dict) or not isinstance(data.get("templates"), list):
        raise TemplateError("expected a mapping with a 'templates' list", f"{path}:1")
    templates = []
    for index, raw in enumerate(data["templates"]):
        try:
            templates.append(Template.model_validate(raw))
        except ValidationError as exc:
            error = exc.errors()[0]
            location = ("templates", index, *error["loc"])
            line = _line_of(root, location) if root is not None else 1
            field = ".".join(str(part) for part in location)
            message = error["msg"].removeprefix("Value error, ")
            raise TemplateError(f"{field}: {message}", f"{path}:{line}") from None
    return templates


@dataclass(frozen=True)
class TemplateLibrary:
    """All template files of a directory, by family; `digest` changes with any byte of any file."""

    templates: tuple[Template, ...]
    digest: str

    def by_family(self) -> dict[str, Template]:
        return {template.family: template for template in self.templates}

    def for_dataset(self, dataset: str) -> list[Template]:
        return [template for template in self.templates if template.dataset == dataset]

    def __iter__(self) -> Iterator[Template]:
        return iter(self.templates)


def load_library(directory: Path | None = None) -> TemplateLibrary:
    """Load every *.yaml below `directory` (the packaged library by default) in a stable order."""
    directory = directory or templates_dir()
    files = sorted(directory.rglob("*.yaml"))
    if not files:
        raise TemplateError("no template files (*.yaml) found", directory)
    digest = hashlib.sha256()
    templates: list[Template] = []
    seen: dict[str, Path] = {}
    for path in files:
        digest.update(path.relative_to(directory).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
        for template in load_template_file(path):
            if template.family in seen:
                raise TemplateError(f"family {template.family!r} is also defined in {seen[template.family]}", path)
            seen[template.family] = path
            templates.append(template)
    return TemplateLibrary(tuple(templates), digest.hexdigest())
