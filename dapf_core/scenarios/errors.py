"""ScenarioError: what every reader and edit raises, one line naming the source, the field and the problem."""

from __future__ import annotations


class ScenarioError(ValueError):
    """A scenario is invalid: `source` (file name, "upload", "edit"), `field` (e.g. "start",
    "obstacles[3]") and `problem` say where and why; str() is the one line '<source>: <field>: <problem>'.

    Control characters from the document (e.g. in a key) are escaped and long parts cut, so the
    line stays one line whatever the input.
    """

    def __init__(self, source: str, field: str, problem: str) -> None:
        super().__init__(source, field, problem)
        self.source = one_line(source, 300)
        self.field = one_line(field, 120)
        self.problem = one_line(problem, 400)

    def __str__(self) -> str:
        return f"{self.source}: {self.field}: {self.problem}"


def fail(source: str, where: str, problem: str) -> ScenarioError:
    return ScenarioError(source, where, problem)


def one_line(text: str, limit: int) -> str:
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))
    return text if len(text) <= limit else text[: limit - 3] + "..."
