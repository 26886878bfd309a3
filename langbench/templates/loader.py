"""Read template YAML files; every error names file:line and the field, never a traceback."""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from dataclasses import dataclass, field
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
            match = next((v for k, v in node.value if getattr(k, "value", None) == key), None)
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
            match = node.value[key]
        else:
            match = None
        if match is None:
            break
        node, line = match, match.start_mark.line + 1
    return line


@dataclass
class ParsedFile:
    """One template file read leniently: the entries that validate, an error for each that does not."""

    path: Path
    templates: list[tuple[int, Template]] = field(default_factory=list)  # (index in the file, template)
    errors: list[TemplateError] = field(default_factory=list)
    root: yaml.Node | None = None

    def where(self, *path: int | str) -> str:
        """'file:line' of a node such as ('templates', 3, 'phrasings', 2)."""
        line = _line_of(self.root, path) if self.root is not None else 1
        return f"{self.path}:{line}"


def parse_template_file(path: Path) -> ParsedFile:
    """Validate every entry of a file, collecting one error per bad entry instead of stopping at the first."""
    parsed = ParsedFile(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        parsed.errors.append(TemplateError(f"cannot read template file ({type(exc).__name__})", f"{path}:1"))
        return parsed
    try:
        parsed.root = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        if mark is not None:
            line = mark.line + 1
        elif isinstance(getattr(exc, "position", None), int):  # a reader error: a character YAML forbids
            line = text.count("\n", 0, exc.position) + 1
        else:
            line = 1
        problem = " ".join(str(getattr(exc, "problem", None) or getattr(exc, "reason", None) or "not valid YAML").split())
        parsed.root = None
        parsed.errors.append(TemplateError(f"YAML: {problem}", f"{path}:{line}"))
        return parsed
    if not isinstance(data, dict) or not isinstance(data.get("templates"), list):
        parsed.errors.append(TemplateError("templates: expected a mapping with a 'templates' list", f"{path}:1"))
        return parsed
    for index, raw in enumerate(data["templates"]):
        try:
            parsed.templates.append((index, Template.model_validate(raw)))
        except ValidationError as exc:
            error = exc.errors()[0]
            location = ("templates", index, *error["loc"], *error.get("ctx", {}).get("field", ()))
            name = ".".join(str(part) for part in location)
            message = " ".join(error["msg"].removeprefix("Value error, ").split())
            parsed.errors.append(TemplateError(f"{name}: {message}", parsed.where(*location)))
    return parsed


def load_template_file(path: Path) -> list[Template]:
    """The templates of one file (a mapping with a `templates:` list); raises its first error."""
    parsed = parse_template_file(path)
    if parsed.errors:
        raise parsed.errors[0]
    return [template for _, template in parsed.templates]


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


def template_files(directory: Path | None = None) -> tuple[Path, list[Path]]:
    """The library directory (the packaged one by default) and its *.yaml files in a stable order."""
    directory = directory or templates_dir()
    files = sorted(directory.rglob("*.yaml"))
    if not files:
        raise TemplateError("no template files (*.yaml) found", directory)
    return directory, files


def load_library(directory: Path | None = None) -> TemplateLibrary:
    """Load every *.yaml below `directory` (the packaged library by default) in a stable order."""
    directory, files = template_files(directory)
    digest = hashlib.sha256()
    templates: list[Template] = []
    seen: dict[str, Path] = {}
    for path in files:
        digest.update(path.relative_to(directory).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
        parsed = parse_template_file(path)
        if parsed.errors:
            raise parsed.errors[0]
        for index, template in parsed.templates:
            if template.family in seen:
                where = parsed.where("templates", index, "family")
                raise TemplateError(f"templates.{index}.family: {template.family!r} is also defined in {seen[template.family]}", where)
            seen[template.family] = path
            templates.append(template)
    return TemplateLibrary(tuple(templates), digest.hexdigest())
