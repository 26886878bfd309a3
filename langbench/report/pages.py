"""The report's HTML: the index (leaderboard, charts, failure shares, a filterable episode list) and one page per episode.

Plain HTML and CSS that open from the file system; the only script is the index's filter, a dozen
hand-written lines that hide the rows whose split, outcome, label or run differ from the choices.
"""

from __future__ import annotations

from html import escape
from typing import Any

from langbench.domain import DOMAIN
from langbench.runs.scores import TITLES, TOTAL, Evaluation, aggregates, evaluation_splits
from langbench.runs.floors import PROBES, Floor
from langbench.runs.trajectory import FailureLabel, TrajectoryRecord
from langbench.report.paper import COLUMNS, PAPER_ROWS

STYLE = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 12px; }
th, td { border: 1px solid #ccc; padding: 2px 6px; white-space: nowrap; text-align: right; vertical-align: top; }
td.text, th.text { text-align: left; }
td.wrap { white-space: normal; }
tr.paper td { color: #777; }
tr.floor td { background: #f4f4f4; font-style: italic; }
tr.invalid td { background: #fff0f0; }
.ok { color: #2b8a3e; font-weight: bold; } .fail { color: #c92a2a; font-weight: bold; }
.charts img { margin: 4px; border: 1px solid #eee; }
.panels { display: flex; gap: 1em; flex-wrap: wrap; }
.panels figure { margin: 0; flex: 1 1 45%; min-width: 320px; }
figcaption { font-weight: bold; }
svg.plan { width: 100%; height: auto; border: 1px solid #ddd; }
.message { border-left: 4px solid #ccc; margin: 0.4em 0; padding: 0.2em 0.6em; white-space: pre-wrap; font-family: monospace; font-size: 12px; }
.message.assistant { border-color: #1f77b4; } .message.system { border-color: #999; color: #555; }
.label { background: #fff3bf; padding: 0.3em 0.6em; border-radius: 4px; }
"""
FILTER = """
function applyFilter() {
  const want = {};
  document.querySelectorAll("select[data-key]").forEach(s => { want[s.dataset.key] = s.value; });
  let shown = 0;
  document.querySelectorAll("#episodes tbody tr").forEach(row => {
    const match = Object.keys(want).every(k => want[k] === "" || row.dataset[k] === want[k]);
    row.style.display = match ? "" : "none";
    shown += match;
  });
  document.getElementById("shown").textContent = shown;
}
document.querySelectorAll("select[data-key]").forEach(s => s.addEventListener("change", applyFilter));
"""


def page(title: str, body: str, script: str = "") -> str:
    scripts = f"<script>{script}</script>" if script else ""
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{escape(title)}</title>'
            f"<style>{STYLE}</style></head><body>{body}{scripts}</body></html>\n")


def _cell(summary: dict[str, Any] | None) -> str:
    if summary is None:
        return "<td>-</td>"
    return (f'<td>{100 * summary["success_rate"]:.1f} &plusmn; {100 * summary["success_rate_se"]:.1f}'
            f'<br><small>clean {100 * summary["clean_success_rate"]:.1f} &plusmn; {100 * summary["clean_success_rate_se"]:.1f}</small>'
            f'<br><small>eff {summary["efficiency"]:.2f} &plusmn; {summary["efficiency_se"]:.2f}</small></td>')


def floor_label(harder: bool) -> str:
    return "reachable without the split's skill" + (" (--harder)" if harder else "")


def _floor_cell(floors: dict[str, Floor], members: tuple[str, ...] | list[str]) -> str:
    """The best probe's success on one split (with what it ignores), or the mean over an aggregate's splits present."""
    present = [floors[s] for s in members if s in floors]
    if not present:
        return "<td>-</td>"
    if len(members) == 1:
        floor = present[0]
        return f'<td>{100 * floor.success_rate:.1f}<br><small>ignores {escape(PROBES[floor.probe][0])}</small></td>'
    return f"<td>{100 * sum(f.success_rate for f in present) / len(present):.1f}<br><small>mean of {len(present)}</small></td>"


def leaderboard(runs: list[tuple[str, Evaluation]], splits: list[str], floors: dict[bool, dict[str, Floor]] | None = None) -> str:
    """Our runs (success % and efficiency with standard errors), each variant's floors, then the paper's rows (success ± std over seeds)."""
    columns = [TOTAL, *aggregates(), *splits]
    head = "".join(f"<th>{escape(TITLES.get(c, c.replace('_', ' ')))}</th>" for c in columns)
    rows = []
    for name, evaluation in runs:
        cells = [_cell(evaluation.aggregate(c)) for c in (TOTAL, *aggregates())]
        cells += [_cell(evaluation.splits[s].to_json()) if s in evaluation.splits else "<td>-</td>" for s in splits]
        rows.append(f'<tr><td class="text">{escape(name)}</td>{"".join(cells)}</tr>')
    for harder, by_split in (floors or {}).items():
        groups = {TOTAL: evaluation_splits(), **aggregates()}
        cells = [_floor_cell(by_split, groups[c]) for c in (TOTAL, *aggregates())] + [_floor_cell(by_split, [s]) for s in splits]
        rows.append(f'<tr class="floor"><td class="text">{escape(floor_label(harder))}</td>{"".join(cells)}</tr>')
    for row in PAPER_ROWS:
        cells = []
        for column in columns:
            if column not in COLUMNS:
                cells.append("<td>-</td>")
                continue
            i = COLUMNS.index(column)
            spread = f" &plusmn; {row.spread[i]:g}" if row.spread else ""
            efficiency = f"<br><small>eff {row.efficiency[i]:.2f}</small>" if row.efficiency else ""
            cells.append(f"<td>{row.success[i]:g}{spread}{efficiency}</td>")
        rows.append(f'<tr class="paper"><td class="text">paper: {escape(row.method)}</td>{"".join(cells)}</tr>')
    return (f'<table><thead><tr><th class="text">run</th>{head}</tr></thead><tbody>{"".join(rows)}</tbody></table>'
            f"<p><small>Ours: success % &plusmn; standard error over episodes; clean = successes that moved no object the goal "
            "does not name off the receptacle it started on (the paper's success allows sweeping everything to the named receptacle); "
            "reachable without the split's skill = the best of the probes that ignore what the split tests (the object words, the "
            "direction, the condition, &ldquo;all&rdquo; or the whole instruction), played on the same episodes: a score at or under it "
            f"shows nothing of that skill; eff = the paper's efficiency 1 - steps/{DOMAIN.budget} for a success, 0 "
            "for a failure. Paper rows (Szot et al., appendix Table 5 and the efficiency table): mean &plusmn; standard deviation over 3 "
            "training seeds where given, for reference; they were measured in Habitat, not here.</small></p>")


def failure_shares(runs: list[tuple[str, Evaluation]], splits: list[str]) -> str:
    """Per run and split, the share of the split's episodes that failed with each label."""
    labels = [label.value for label in FailureLabel]
    blocks = []
    for name, evaluation in runs:
        counts = {s: evaluation.splits[s].failures() for s in splits if s in evaluation.splits}
        used = [label for label in labels if any(label in c for c in counts.values())]
        head = "".join(f"<th>{escape(label)}</th>" for label in used)
        rows = "".join(
            f'<tr><td class="text">{escape(s)}</td>'
            + "".join(f"<td>{100 * c.get(label, 0) / evaluation.splits[s].episodes:.0f}%</td>" if c.get(label) else "<td></td>" for label in used)
            + "</tr>" for s, c in counts.items())
        blocks.append(f"<h3>{escape(name)}</h3><table><thead><tr><th class='text'>split</th>{head}</tr></thead><tbody>{rows}</tbody></table>")
    return "".join(blocks)


def episode_index(rows: list[tuple[str, str, TrajectoryRecord]]) -> str:
    """The episode list of every run (run name, link, record) with select boxes that filter it."""
    def options(key: str, values: list[str]) -> str:
        choices = "".join(f'<option value="{escape(v)}">{escape(v)}</option>' for v in values)
        return f'<label>{key} <select data-key="{key}"><option value="">all</option>{choices}</select></label> '

    runs = list(dict.fromkeys(run for run, _, _ in rows))
    splits = list(dict.fromkeys(r.split for _, _, r in rows))
    labels = [label.value for label in FailureLabel if any(r.label is label for _, _, r in rows)]
    body = []
    for run, link, r in rows:
        outcome = "success" if r.success else "failure"
        label = r.label.value if r.label else ""
        body.append(f'<tr data-run="{escape(run)}" data-split="{escape(r.split)}" data-outcome="{outcome}" data-label="{label}">'
                    f'<td class="text">{escape(run)}</td><td class="text">{escape(r.split)}</td>'
                    f'<td class="text"><a href="{escape(link)}">{escape(r.episode_id)}</a></td>'
                    f'<td class="text {"ok" if r.success else "fail"}">{outcome}</td><td class="text">{label}</td>'
                    f'<td>{r.steps_taken}</td><td class="text wrap">{escape(r.instruction)}</td></tr>')
    controls = options("run", runs) + options("split", splits) + options("outcome", ["success", "failure"]) + options("label", labels)
    return (f"<p>{controls} <span id='shown'>{len(rows)}</span> episodes shown</p>"
            "<table id='episodes'><thead><tr><th class='text'>run</th><th class='text'>split</th><th class='text'>episode</th>"
            "<th class='text'>outcome</th><th class='text'>label</th><th>skills</th><th class='text'>instruction</th></tr></thead>"
            f"<tbody>{''.join(body)}</tbody></table>")


def episode_page(run: str, record: TrajectoryRecord, panels: str, system_prompt: str | None, index_link: str) -> str:
    """One episode of one run: instruction, outcome and label, the two routes, the goal's facts, the steps, the conversation."""
    outcome = '<span class="ok">success</span>' if record.success else '<span class="fail">failure</span>'
    label = (f'<p class="label"><b>{record.label.value}</b>: {escape(record.explanation or "")}</p>' if record.label else "")
    facts = "".join(f'<tr><td class="text">{escape(f.fact)}</td><td>{"yes" if f.start else "no"}</td><td>{"yes" if f.end else "no"}</td></tr>'
                    for f in record.goal_facts)
    steps = "".join(
        f'<tr class="{"" if s.valid else "invalid"}"><td>{i}</td><td class="text">{escape(s.skill)}</td>'
        f'<td class="text">{"valid" if s.valid else "invalid: " + escape(s.failure or "")}</td><td>{s.reward:+.2f}</td>'
        f'<td>{s.subgoals_reached}/{record.subgoals}</td><td class="text wrap">{escape(s.feedback)}</td></tr>'
        for i, s in enumerate(record.steps, start=1))
    body = [f'<p><a href="{escape(index_link)}">&larr; all episodes</a></p>',
            f"<h1>{escape(record.episode_id)}</h1><p><b>&ldquo;{escape(record.instruction)}&rdquo;</b></p>",
            f"<p>{escape(run)} &middot; split {escape(record.split)} &middot; house {escape(record.house_id)} &middot; {outcome} "
            f"({record.end.value}) after {record.steps_taken} skills; the optimal plan takes {record.reference_steps}; "
            f"subgoals reached {record.subgoals_reached} of {record.subgoals}</p>", label,
            f'<div class="panels">{panels}</div>',
            f"<h2>Goal</h2><p><code>{escape(record.goal_pddl)}</code></p>",
            f"<table><thead><tr><th class='text'>fact</th><th>at the start</th><th>at the end</th></tr></thead><tbody>{facts}</tbody></table>",
            "<h2>Steps</h2><table><thead><tr><th>#</th><th class='text'>skill</th><th class='text'>valid</th><th>reward</th>"
            f"<th>subgoals</th><th class='text'>feedback</th></tr></thead><tbody>{steps}</tbody></table>"]
    if record.messages is not None:
        body.append(_conversation(record, system_prompt))
    return page(f"{record.episode_id} - {run}", "".join(body))


def _conversation(record: TrajectoryRecord, system_prompt: str | None) -> str:
    messages = [f'<div class="message system"><b>system</b> (run.json\'s template, rendered for this house)\n{escape(system_prompt)}</div>'] \
        if system_prompt else []
    replies = iter(record.requests or [])
    for message in record.messages or []:
        extra = ""
        if message.role == "assistant":
            request = next(replies, None)
            if request is not None:
                extra = (f"\n<small>parsed: {escape(', '.join(request.skills) or 'no skill')}; finish_reason {escape(str(request.finish_reason))}; "
                         f"{request.prompt_tokens}+{request.completion_tokens} tokens; {request.latency:.2f} s</small>")
        messages.append(f'<div class="message {escape(message.role)}"><b>{escape(message.role)}</b>\n{escape(message.text())}{extra}</div>')
    return f"<h2>Conversation</h2>{''.join(messages)}"
