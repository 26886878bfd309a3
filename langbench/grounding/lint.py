"""Check a template library beyond its schema: names, types, satisfiability, splits, grammar, attachment, with file:line.

The loader already rejects what one entry alone gets wrong (unknown or missing placeholders,
bad forms); lint reports those for every entry of every file, then checks what needs the
catalogue or the whole library: unknown types, goal arguments of the wrong kind, constraints
no binding satisfies, phrasings shared between train and evaluation, held-out categories that
a train family could bind, the article/plural mistakes a phrasing can make, and a
destination that can read as where the object lies.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from langbench.domain import LOCATION, argument_kinds
from langbench.episodes.splits import CategorySet, SplitSpec
from langbench.grounding.bind import candidates, partners
from langbench.grounding.referring import descriptions
from langbench.grounding.space import pattern_key
from langbench.logic import And, Atom, Exists, Expr, ForAll, Not, Or
from langbench.logic.expr import PLACEHOLDER
from langbench.templates.loader import ParsedFile, parse_template_file, template_files
from langbench.templates.schema import TRAIN_DATASET, Refer, Template
from langbench.world import Catalogue, load_catalogue
from langbench.world.catalogue import PICKABLE, RECEPTACLE

MIN_TRAIN_PHRASINGS = 11
FIELD_TEXT = re.compile(r"\{[^}]*\}")  # a slot, left out when reading a phrasing's own words
_GRAMMAR = (
    (re.compile(r"\b(a|an) \{[a-z0-9_]+(:[a-z]+)?\}", re.I), "write {name:a}, not a literal article before a slot"),
    (re.compile(r"\b(all|all of the|all the|many|several|both) \{[a-z0-9_]+(:a)?\}", re.I), "a quantity word needs {name:plural}"),
    (re.compile(r"\b(every|each|one|this|that|a|an) \{[a-z0-9_]+:plural\}", re.I), "'every'/'each'/'one' take the singular {name}"),
    (re.compile(r"\b(the|this|that|every|each|no) \{[a-z0-9_]+:a\}", re.I), "a determiner before {name:a} doubles the article"),
    (re.compile(r"\s{2,}"), "doubled space"),
)


@dataclass(frozen=True, slots=True)
class Finding:
    """One problem: where it is (file:line) and what is wrong."""

    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


def _goal_nodes(expr: Expr, bound: dict[str, str]) -> list[tuple[Expr, dict[str, str]]]:
    """Every node of the goal with the variables in scope (variable -> quantified type)."""
    found = [(expr, bound)]
    if isinstance(expr, (And, Or)):
        for child in expr.children:
            found += _goal_nodes(child, bound)
    elif isinstance(expr, Not):
        found += _goal_nodes(expr.child, bound)
    elif isinstance(expr, (Exists, ForAll)):
        found += _goal_nodes(expr.body, {**bound, expr.var: expr.type})
    return found


def _kind_of(term: str, template: Template, catalogue: Catalogue, bound: Mapping[str, str]) -> str | None:
    """The catalogue type a goal term stands for, None when it names nothing known."""
    match = PLACEHOLDER.match(term)
    if match:
        placeholder = template.placeholders.get(match.group(1))
        return placeholder.type if placeholder else None
    if term in bound:
        return _kind_of(bound[term], template, catalogue, {})
    if term in catalogue.receptacles:
        return catalogue.receptacle_type(term)
    return term if term in catalogue.supertypes else None


def check_goal(template: Template, catalogue: Catalogue) -> list[str]:
    """Unknown predicates and types, unbound variables, and arguments of the wrong kind."""
    problems = []
    for node, bound in _goal_nodes(template.goal_tree, {}):
        if isinstance(node, (Exists, ForAll)):
            kind = _kind_of(node.type, template, catalogue, {})
            if kind is None or not catalogue.is_a(kind, PICKABLE):
                problems.append(f"quantifier over {node.type!r}, which is not an object type")
        if not isinstance(node, Atom):
            continue
        expected = argument_kinds(node.predicate)
        if expected is None:
            problems.append(f"unknown predicate {node.predicate!r}")
            continue
        if len(node.args) != len(expected):
            problems.append(f"{node.predicate} takes {len(expected)} arguments, got {len(node.args)}")
            continue
        for arg, want in zip(node.args, expected):
            if arg.startswith("?") and arg not in bound:
                problems.append(f"variable {arg} is not bound by a quantifier")
                continue
            kind = _kind_of(arg, template, catalogue, bound)
            want = RECEPTACLE if want == LOCATION else want  # a goal can name no location but a receptacle
            if kind is None:
                problems.append(f"{node.predicate}: {arg!r} names nothing in the catalogue")
            elif not catalogue.is_a(kind, want):
                problems.append(f"{node.predicate}: {arg!r} is a {kind}, expected a {want}")
    return problems


def _satisfiable(template: Template, pools: dict[str, list[str]]) -> bool:
    """Whether some binding gives every placeholder a candidate and keeps every distinct pair apart."""
    names = sorted(pools, key=lambda n: len(pools[n]))
    binding: dict[str, str] = {}

    def extend(position: int) -> bool:
        if position == len(names):
            return True
        name = names[position]
        taken = {binding[o] for o in partners(template, name) if o in binding}
        for entity in pools[name]:
            if entity not in taken:
                binding[name] = entity
                if extend(position + 1):
                    return True
        binding.pop(name, None)
        return False

    return extend(0)


def check_constraints(template: Template, catalogue: Catalogue, parsed: ParsedFile, index: int) -> list[Finding]:
    """Types that exist, starts and start_open that make sense, and a binding that satisfies them all."""
    at = lambda *path: parsed.where("templates", index, *path)  # noqa: E731
    findings = []
    categories = catalogue.training_categories
    pools = {}
    for name, placeholder in template.placeholders.items():
        if placeholder.type not in catalogue.supertypes:
            findings.append(Finding(at("placeholders", name, "type"), f"placeholder {name!r}: unknown type {placeholder.type!r}"))
            continue
        for entity in placeholder.exclude:
            if entity not in catalogue.categories and entity not in catalogue.receptacles:
                findings.append(Finding(at("placeholders", name, "exclude"), f"placeholder {name!r}: excludes unknown {entity!r}"))
        pool = catalogue.heldout_categories if placeholder.heldout else categories  # a heldout slot draws only held-out objects
        pools[name] = candidates(template, name, catalogue, pool)
        if not pools[name]:
            findings.append(Finding(at("placeholders", name), f"placeholder {name!r}: no entity can fill it (unsatisfiable)"))
        is_object = catalogue.is_a(placeholder.type, PICKABLE)
        if placeholder.refer in (Refer.APPEARANCE, Refer.USE) and not is_object:
            findings.append(Finding(at("placeholders", name, "refer"), f"placeholder {name!r}: refer {placeholder.refer.value} needs an object type"))
        if placeholder.refer is Refer.POSITION and is_object:
            findings.append(Finding(at("placeholders", name, "refer"), f"placeholder {name!r}: refer position needs a receptacle type"))
        if placeholder.refer is Refer.APPEARANCE and is_object and not any(descriptions(c, catalogue) for c in pools[name]):
            findings.append(Finding(at("placeholders", name, "refer"), f"placeholder {name!r}: no candidate has an unambiguous description"))
    types = {name: p.type for name, p in template.placeholders.items()}
    for position, start in enumerate(template.starts):
        if types[start.object] in catalogue.supertypes and not catalogue.is_a(types[start.object], PICKABLE):
            findings.append(Finding(at("starts", position, "object"), f"starts: {start.object!r} is not an object placeholder"))
        if types[start.at] in catalogue.supertypes and not catalogue.is_a(types[start.at], RECEPTACLE):
            findings.append(Finding(at("starts", position, "at"), f"starts: {start.at!r} is not a receptacle placeholder"))
    started = {start.object for start in template.starts}
    for name, placeholder in template.placeholders.items():
        if placeholder.type in catalogue.supertypes and catalogue.is_a(placeholder.type, PICKABLE) and name not in started:
            findings.append(Finding(at("placeholders", name), f"object placeholder {name!r} has no starts entry, so the scene may lack it"))
    for name in template.start_open:
        kind = types.get(name) or (catalogue.receptacle_type(name) if name in catalogue.receptacles else None)
        if kind is None or kind not in catalogue.supertypes or not catalogue.is_a(kind, "container"):
            findings.append(Finding(at("start_open", name), f"start_open: {name!r} is not a container (placeholder or receptacle)"))
    if len(pools) == len(template.placeholders) and all(pools.values()) and not _satisfiable(template, pools):
        findings.append(Finding(at("distinct"), "no binding keeps every distinct pair apart (unsatisfiable)"))
    return findings


def check_heldout(template: Template, catalogue: Catalogue, parsed: ParsedFile, index: int) -> list[Finding]:
    """A train family may never bind, mention or quantify over a held-out category."""
    at = lambda *path: parsed.where("templates", index, *path)  # noqa: E731
    heldout = set(catalogue.heldout_categories)
    findings = []
    for name, placeholder in template.placeholders.items():
        if placeholder.heldout or placeholder.type in heldout:
            findings.append(Finding(at("placeholders", name), f"train placeholder {name!r} would bind a held-out category"))
    for node, _ in _goal_nodes(template.goal_tree, {}):
        terms = (node.type,) if isinstance(node, (Exists, ForAll)) else node.args if isinstance(node, Atom) else ()
        for term in terms:
            if term in heldout:
                findings.append(Finding(at("goal"), f"train goal names held-out category {term!r}"))
    nouns = {catalogue.categories[c].noun.lower() for c in heldout}
    for position, phrasing in enumerate(template.phrasings):
        words = " ".join(re.findall(r"[a-z']+", FIELD_TEXT.sub(" ", phrasing.lower())))
        for noun in sorted(nouns):
            if re.search(rf"\b{re.escape(noun)}\b", words):
                findings.append(Finding(at("phrasings", position), f"train phrasing mentions held-out {noun!r}"))
    return findings


ALL_INSTANCES = re.compile(r"\b(every|each|all)\b", re.I)


def check_no_for_all(template: Template, parsed: ParsedFile, index: int) -> list[Finding]:
    """A train family never quantifies over all instances: no forall, no 'every'/'each'/'all', one instance per start.

    The paper: the agent has never seen the concept of 'for all' in training (Multiple Objects tests it).
    """
    at = lambda *path: parsed.where("templates", index, *path)  # noqa: E731
    findings = []
    if any(isinstance(node, ForAll) for node, _ in _goal_nodes(template.goal_tree, {})):
        findings.append(Finding(at("goal"), "train goal has a forall; 'for all' is kept for evaluation"))
    for position, phrasing in enumerate(template.phrasings):
        if ALL_INSTANCES.search(FIELD_TEXT.sub(" ", phrasing)):
            findings.append(Finding(at("phrasings", position), f"train phrasing speaks of every instance: {phrasing!r}"))
    for position, start in enumerate(template.starts):
        if start.count != (1, 1):
            findings.append(Finding(at("starts", position, "count"), "train starts place one instance; several make the goal an implicit 'for all'"))
    return findings


def check_grammar(template: Template, parsed: ParsedFile, index: int) -> list[Finding]:
    """Literal articles before slots, 'all the {x}' without a plural, and the like."""
    findings = []
    for position, phrasing in enumerate(template.phrasings):
        for pattern, message in _GRAMMAR:
            if pattern.search(phrasing):
                findings.append(Finding(parsed.where("templates", index, "phrasings", position), f"{message}: {phrasing!r}"))
    return findings


_STATIVE = re.compile(r"\b(on|in|inside|at)( top of)? the $", re.I)  # "where it is", not "where it goes" (to, onto, into)
_FOUND = re.compile(r"\b(find|finds|found|see|spot|locate|notice|come across|you|that|which|lying|sitting|resting)\b", re.I)
_PLACING = re.compile(r"\b(put|place|set|move|bring|take|carry|leave|store|pack|drop|stack|return|get|go|goes|belongs?|should|them|it)\b", re.I)


def _destinations(template: Template) -> set[str]:
    """Placeholders the goal puts an object on or in (a receptacle argument no start places objects at)."""
    sources = {start.at for start in template.starts}
    named = {match.group(1) for node, _ in _goal_nodes(template.goal_tree, {}) if isinstance(node, Atom)
             for arg in node.args[1:] if (match := PLACEHOLDER.match(arg))}
    return named - sources


def check_attachment(template: Template, parsed: ParsedFile, index: int) -> list[Finding]:
    """A destination that can attach to the object instead of the verb: "gather every book you can find on the counter".

    Flagged: a destination slot after "on/in/at the", following an object slot by a clause that tells where
    the object is found ("you can find", "that is", "lying") with no verb or pronoun of placing between them,
    so the phrase reads as where the objects lie, not where they go.
    """
    findings = []
    destinations = _destinations(template)
    objects = {name for name in template.placeholders if name not in {start.at for start in template.starts}} - destinations
    for position, phrasing in enumerate(template.phrasings):
        slots = [(m.start(), m.end(), m.group(1)) for m in re.finditer(r"\{([a-z0-9_]+)(?::[a-z]+)?\}", phrasing)]
        for (_, end, first), (start, _, second) in zip(slots, slots[1:]):
            between = phrasing[end:start]
            if (first in objects and second in destinations and _STATIVE.search(between) and _FOUND.search(between)
                    and not _PLACING.search(between)):
                findings.append(Finding(parsed.where("templates", index, "phrasings", position),
                                        f"{{{second}}} can attach to {{{first}}} (where it lies) instead of the verb (where it goes): {phrasing!r}"))
    return findings


def check_mixes(template: Template, splits: Mapping[str, SplitSpec], parsed: ParsedFile, index: int) -> list[Finding]:
    """A family drawn on by a split whose mix leaves its task type out would silently get no episodes there."""
    return [Finding(parsed.where("templates", index, "type"),
                    f"split {name}'s mix does not list task type {template.type!r}, so family {template.family!r} would get "
                    f"no episodes there: give the type a weight (0 leaves it out on purpose)")
            for name, spec in sorted(splits.items()) if template.dataset in spec.datasets and spec.unmixed(template.type)]


def lint_library(directory: Path | None = None, catalogue: Catalogue | None = None, splits: Mapping[str, SplitSpec] | None = None) -> list[Finding]:
    """Every problem of every template file below `directory` (the packaged library by default).

    With `splits` (data/splits.yaml), also what a split does with the families: a family whose task type
    its split's mix leaves out, and a split that draws on train families with categories 'all'
    ('heldout' is how Novel Objects reuses the train phrasings).
    """
    splits = splits or {}
    catalogue = catalogue or load_catalogue()
    directory, files = template_files(directory)
    findings: list[Finding] = []
    seen: dict[str, str] = {}
    patterns: dict[str, dict[str, str]] = {}  # dataset side (train / evaluation) -> pattern -> where
    for path in files:
        parsed = parse_template_file(path)
        findings += [Finding(error.where or str(path), error.message) for error in parsed.errors]
        for index, template in parsed.templates:
            where = parsed.where("templates", index, "family")
            if template.family in seen:
                findings.append(Finding(where, f"family {template.family!r} is also defined at {seen[template.family]}"))
            seen.setdefault(template.family, where)
            findings += [Finding(parsed.where("templates", index, "goal"), p) for p in check_goal(template, catalogue)]
            findings += check_constraints(template, catalogue, parsed, index)
            findings += check_grammar(template, parsed, index)
            findings += check_attachment(template, parsed, index)
            findings += check_mixes(template, splits, parsed, index)
            if template.dataset == TRAIN_DATASET:
                findings += check_heldout(template, catalogue, parsed, index)
                findings += check_no_for_all(template, parsed, index)
                if len(template.phrasings) < MIN_TRAIN_PHRASINGS:
                    findings.append(Finding(parsed.where("templates", index, "phrasings"), f"train family has {len(template.phrasings)} phrasings, needs {MIN_TRAIN_PHRASINGS}"))
            side = "train" if template.dataset == TRAIN_DATASET else "evaluation"
            other = "evaluation" if side == "train" else "train"
            for position, phrasing in enumerate(template.phrasings):
                key = pattern_key(phrasing)
                here = parsed.where("templates", index, "phrasings", position)
                if key in patterns.get(other, {}):
                    findings.append(Finding(here, f"phrasing is shared between train and evaluation (also at {patterns[other][key]}): {phrasing!r}"))
                patterns.setdefault(side, {}).setdefault(key, here)
    for split, spec in sorted(splits.items()):
        if TRAIN_DATASET in spec.datasets and spec.categories is CategorySet.ALL:  # 'heldout' is Novel Objects: train phrasings, only new objects
            findings.append(Finding(f"split {split}", "draws on train families with categories 'all'; held-out objects would fill train placeholders beside training ones"))
    return findings
