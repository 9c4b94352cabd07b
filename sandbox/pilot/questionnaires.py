"""The questionnaires given after each condition: items, response scales, scoring, reliability.

RoSAS, the Robotic Social Attributes Scale: C. M. Carpinella, A. B. Wyman, M. A. Perez and
S. J. Stroessner, "The Robotic Social Attributes Scale (RoSAS): Development and Validation",
Proc. ACM/IEEE HRI 2017, pp. 254-262. 18 single-word items in three subscales (warmth,
competence, discomfort), in its original form: one list in random order, each rated on a
nine-point scale from 1 = "Definitely not associated" to 9 = "Definitely associated"
(5 = "Neutral").

Fluency in HRI: G. Hoffman, "Evaluating Fluency in Human-Robot Collaboration", IEEE
Transactions on Human-Machine Systems 49(3), 2019, pp. 209-218. The seven items the study of
Yang & Mavrogiannis (HRI 2025) used, rated from 1 = "Strongly disagree" to 7 = "Strongly
agree"; the two items marked reverse are scored 8 - x.

Scoring: a subscale score is the mean of its items after reversal, and needs every item of the
subscale (an incomplete subscale is missing, and reported as such). Cronbach's alpha per
subscale: k/(k-1) * (1 - sum of item variances / variance of the sum), variances with ddof=1,
over the complete responses.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Item:
    """One item: `id` (`rosas.capable`), the exact text, its subscale, and reverse scoring."""

    id: str
    text: str
    questionnaire: str
    subscale: str
    reverse: bool = False


@dataclass(frozen=True)
class Questionnaire:
    """A questionnaire: the instruction shown above each item, the scale and the anchors."""

    id: str
    title: str
    prompt: str
    low: int
    high: int
    anchors: tuple[tuple[int, str], ...]
    items: tuple[Item, ...]

    @property
    def points(self) -> int:
        """Number of response options."""
        return self.high - self.low + 1


def _rosas() -> Questionnaire:
    words = {
        "warmth": ("Feeling", "Happy", "Organic", "Compassionate", "Social", "Emotional"),
        "competence": (
            "Knowledgeable",
            "Interactive",
            "Responsive",
            "Capable",
            "Competent",
            "Reliable",
        ),
        "discomfort": ("Aggressive", "Awful", "Scary", "Awkward", "Dangerous", "Strange"),
    }
    items = tuple(
        Item(f"rosas.{w.lower()}", w, "rosas", sub) for sub, ws in words.items() for w in ws
    )
    return Questionnaire(
        "rosas",
        "RoSAS",
        "How closely is this word associated with the robot you just worked with?",
        1,
        9,
        ((1, "Definitely not associated"), (5, "Neutral"), (9, "Definitely associated")),
        items,
    )


def _fluency() -> Questionnaire:
    texts = (
        ("fluently", "The human-robot team worked fluently together.", False),
        ("unintelligent", "The robot was unintelligent.", True),
        ("trustworthy", "The robot was trustworthy.", False),
        ("uncooperative", "The robot was uncooperative.", True),
        ("contributed", "The robot contributed to the fluency of the collaboration.", False),
        ("committed", "The robot was committed to the success of the team.", False),
        ("important", "The robot had an important contribution to the success of the team.", False),
    )
    items = tuple(Item(f"fluency.{k}", t, "fluency", "fluency", r) for k, t, r in texts)
    return Questionnaire(
        "fluency",
        "Fluency in HRI",
        "How much do you agree with this statement about the robot you just worked with?",
        1,
        7,
        ((1, "Strongly disagree"), (7, "Strongly agree")),
        items,
    )


QUESTIONNAIRES: dict[str, Questionnaire] = {q.id: q for q in (_rosas(), _fluency())}
ITEMS: dict[str, Item] = {i.id: i for q in QUESTIONNAIRES.values() for i in q.items}
SUBSCALES: dict[str, tuple[str, ...]] = {}
for _item in ITEMS.values():
    SUBSCALES.setdefault(_item.subscale, ())
    SUBSCALES[_item.subscale] += (_item.id,)
SUBSCALE_OF = {s: ITEMS[ids[0]].questionnaire for s, ids in SUBSCALES.items()}


def questionnaire_of(item_id: str) -> Questionnaire:
    """The questionnaire an item belongs to."""
    return QUESTIONNAIRES[ITEMS[item_id].questionnaire]


def item_order(questionnaires: Sequence[str], seed: int) -> list[str]:
    """Item ids in presentation order: the questionnaires in the given order, the items of each
    shuffled by a Generator seeded with `seed` (one seed per participant and condition)."""
    rng = np.random.default_rng(seed)
    out: list[str] = []
    for qid in questionnaires:
        ids = [i.id for i in QUESTIONNAIRES[qid].items]
        out.extend(ids[j] for j in rng.permutation(len(ids)))
    return out


def check_answer(item_id: str, value: object) -> int:
    """`value` as an int within the item's scale; raises ValueError naming item and range."""
    q = questionnaire_of(item_id)
    if isinstance(value, bool) or not isinstance(value, int) or not q.low <= value <= q.high:
        raise ValueError(f"{item_id}: expected an integer {q.low}..{q.high}, got {value!r}")
    return value


def score(item_id: str, raw: int) -> int:
    """The scored value of a raw answer (reverse items: low + high - raw, i.e. 8 - x on 1..7)."""
    q = questionnaire_of(item_id)
    return q.low + q.high - raw if ITEMS[item_id].reverse else raw


def subscale_scores(answers: Mapping[str, int]) -> dict[str, float | None]:
    """Mean scored value per subscale; None when any item of the subscale is unanswered."""
    out: dict[str, float | None] = {}
    for sub, ids in SUBSCALES.items():
        complete = all(i in answers for i in ids)
        out[sub] = float(np.mean([score(i, answers[i]) for i in ids])) if complete else None
    return out


def item_matrix(responses: Sequence[Mapping[str, int]], subscale: str) -> np.ndarray:
    """Scored answers `(n_complete, k)` of the responses that answered every item of `subscale`."""
    ids = SUBSCALES[subscale]
    rows = [[score(i, r[i]) for i in ids] for r in responses if all(i in r for i in ids)]
    return np.array(rows, dtype=float).reshape(-1, len(ids))


def cronbach_alpha(x: np.ndarray) -> float:
    """Cronbach's alpha of an `(n respondents, k items)` matrix; NaN when n < 2, k < 2 or the
    total has no variance."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[0] < 2 or x.shape[1] < 2:
        return float("nan")
    k = x.shape[1]
    total_var = float(np.var(x.sum(axis=1), ddof=1))
    if total_var == 0.0:
        return float("nan")
    return float(k / (k - 1) * (1.0 - np.var(x, axis=0, ddof=1).sum() / total_var))


def simulated_answers(
    item_ids: Sequence[str], rng: np.random.Generator, *, spread: float = 0.2, noise: float = 0.2
) -> dict[str, int]:
    """Random answers of a simulated respondent (for `--auto`), with a seeded Generator.

    Each subscale gets a latent level z ~ N(0, 1); an item is answered at
    mid + (z * spread + e) * (high - low) with e ~ N(0, noise), rounded and clipped, and mirrored
    for reverse items; so items of a subscale agree with each other as real answers do (with
    the defaults, Cronbach's alpha near 0.85, about what the study reported).
    """
    latent = {s: float(rng.normal()) for s in SUBSCALES}
    out: dict[str, int] = {}
    for iid in item_ids:
        q, item = questionnaire_of(iid), ITEMS[iid]
        mid, span = 0.5 * (q.low + q.high), q.high - q.low
        v = mid + (latent[item.subscale] * spread + rng.normal(0.0, noise)) * span
        v = int(np.clip(np.rint(v), q.low, q.high))
        out[iid] = q.low + q.high - v if item.reverse else v
    return out
