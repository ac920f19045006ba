"""The experiment's final table: one row a robot, the paper's questions as columns."""
from __future__ import annotations

from .turn import Outcome

PHASES = ("find", "match", "run", "learn")


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def rows(outcomes: list[Outcome]) -> list[list[str]]:
    head = ["robot", "room", "feasible before", "after download", "downloaded", "door", "steps", "result", "bottle over",
            "simulated s"] + [f"{p} s" for p in PHASES] + ["wall s"]
    body = [head]
    for o in outcomes:
        body.append([o.robot.name, o.robot.room, _yes(o.feasible_before), _yes(o.feasible_after),
                     ", ".join(o.downloaded) or "-", o.door or "-", str(o.steps), o.result.split(":")[0], o.bottle_on or "-",
                     f"{o.simulated:.1f}"] + [f"{o.times.get(p, 0.0):.1f}" for p in PHASES] +
                    [f"{o.times.get('total', 0.0):.1f}"])
    return body


def table(outcomes: list[Outcome], wall: float) -> list[str]:
    """The table as Markdown lines, then the verdict and the whole run's wall time."""
    body = rows(outcomes)
    lines = ["| " + " | ".join(body[0]) + " |", "|" + "---|" * len(body[0])]
    lines += ["| " + " | ".join(r) + " |" for r in body[1:]]
    served = sum(o.success for o in outcomes)
    lines.append(f"{served} of {len(outcomes)} robots served the drink; {wall:.1f} s wall")
    for o in outcomes:
        if not o.success:
            lines.append(f"robot {o.robot.number} ({o.robot.name}): {o.result}")
    return lines
