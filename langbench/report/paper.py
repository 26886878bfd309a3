"""The paper's published rows, for reference beside ours (Szot et al., appendix Table 5 and the efficiency table).

Success in %, mean and standard deviation over 3 training seeds where the paper gives one (its ± is a
standard deviation over seeds, not our standard error over episodes); efficiency for one seed. Facts
copied from the paper, not measured here.
"""

from __future__ import annotations

from dataclasses import dataclass

COLUMNS = (  # the paper's column order: aggregates, then the eleven datasets
    "total", "behavior_generalization", "paraphrastic_robustness", "train", "new_scenes", "rephrasing", "novel_objects",
    "multiple_rearrangements", "referring_expressions", "context", "irrelevant_text", "multiple_objects",
    "spatial_relationships", "conditional_instructions",
)


@dataclass(frozen=True)
class PaperRow:
    method: str
    success: tuple[float, ...]  # per COLUMNS, in %
    spread: tuple[float, ...] | None  # ± (standard deviation over seeds), or None when the paper gives none
    efficiency: tuple[float, ...] | None

    def success_of(self, column: str) -> float:
        return self.success[COLUMNS.index(column)]


PAPER_ROWS = (
    PaperRow("LLaRP", (42, 45, 38, 99, 96, 92, 95, 47, 26, 34, 32, 0, 8, 39), (2, 3, 1, 1, 4, 2, 4, 5, 2, 2, 2, 1, 1, 3),
             (0.32, 0.35, 0.30, 0.82, 0.79, 0.73, 0.82, 0.32, 0.21, 0.28, 0.23, 0.01, 0.05, 0.27)),
    PaperRow("LLaRP-Scratch", (17, 18, 16, 90, 90, 59, 58, 15, 3, 4, 13, 0, 3, 1), (4, 5, 3, 9, 9, 13, 16, 6, 1, 3, 4, 0, 3, 1),
             (0.17, 0.19, 0.16, 0.84, 0.79, 0.58, 0.60, 0.15, 0.01, 0.01, 0.17, 0.00, 0.02, 0.01)),
    PaperRow("LSTM-Flan", (25, 28, 23, 98, 95, 85, 83, 19, 6, 15, 5, 0, 4, 10), (1, 1, 1, 1, 8, 2, 3, 4, 1, 3, 2, 0, 4, 6),
             (0.20, 0.21, 0.19, 0.82, 0.79, 0.76, 0.69, 0.11, 0.06, 0.09, 0.04, 0.00, 0.00, 0.06)),
    PaperRow("LSTM-LLaMA", (2, 0, 3, 31, 15, 12, 1, 0, 1, 0, 0, 0, 2, 0), (1, 0, 2, 2, 2, 3, 1, 1, 2, 1, 1, 0, 4, 0),
             (0.01, 0.00, 0.01, 0.29, 0.12, 0.07, 0.00, 0.00, 0.00, 0.00, 0.00, 0.00, 0.00, 0.00)),
    PaperRow("ZS-ChatGPT", (22, 23, 21, 57, 52, 58, 61, 24, 24, 10, 11, 2, 0, 5), None,
             (0.19, 0.21, 0.18, 0.52, 0.45, 0.50, 0.53, 0.24, 0.20, 0.08, 0.09, 0.01, 0.00, 0.04)),
    PaperRow("ZS-LLaMA", (12, 14, 10, 54, 41, 34, 50, 6, 3, 5, 6, 0, 0, 0), None,
             (0.12, 0.12, 0.12, 0.50, 0.36, 0.28, 0.44, 0.05, 0.03, 0.22, 0.05, 0.00, 0.00, 0.00)),
    PaperRow("ZS-Flamingo", (6, 8, 4, 24, 14, 18, 24, 8, 0, 0, 2, 2, 0, 0), None,
             (0.05, 0.07, 0.03, 0.22, 0.13, 0.16, 0.21, 0.07, 0.00, 0.00, 0.00, 0.00, 0.00, 0.00)),
)
