"""A Griffe extension that adds a pydantic model's fields made at run time to its documentation.

`onlineq.config.TrainConfig` inherits its learner fields from `LearnerConfig`, which
`pydantic.create_model` makes from the core's table of learner fields (issue 27: one home for
each learner option), so static analysis sees none of them. For each listed class, this
extension imports the class (as Griffe's guide "Inspecting specific objects" does) and adds
every field that static analysis missed as a pydantic field: its type, default and description
(the table's help); the fields the class declares itself get their description as docstring
(griffe_pydantic, not seeing a model, would leave them undocumented and hidden).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import griffe

logger = griffe.get_logger("onlineq_griffe_inspect")
_NAMESPACE = "griffe_pydantic"  # where griffe_pydantic's templates read a field's extras


class InspectSpecificObjects(griffe.Extension):
    """Adds the run-time fields of the pydantic models listed in `objects` (class paths)."""

    def __init__(self, objects: list[str]) -> None:
        self.objects = set(objects)

    def on_class_members(self, *, cls: griffe.Class, **kwargs: Any) -> None:
        if cls.path not in self.objects:
            return
        try:
            model = griffe.dynamic_import(cls.path)
        except ImportError as error:
            logger.warning(f"could not import {cls.path}: {error}")
            return
        for name, field in model.model_fields.items():
            attr = cls.members.get(name)
            if not isinstance(attr, griffe.Attribute):  # made at run time: a new member
                attr = griffe.Attribute(
                    name,
                    lineno=cls.lineno,  # before the class's own fields, as in the model
                    endlineno=cls.lineno,
                    value=repr(field.default),
                    annotation=_annotation(field.annotation),
                )
                cls.set_member(name, attr)
            # griffe_pydantic does not see a model whose base is made at run time: label the
            # class's own fields too, with the description as their docstring
            attr.labels |= {"pydantic-field"}
            if not attr.docstring:
                attr.docstring = griffe.Docstring(field.description or "", parent=attr)
            attr.extra[_NAMESPACE]["constraints"] = _constraints(field.metadata)


def _annotation(annotation: Any) -> str:
    """A type as the reader writes it (``float``, ``Literal['standard', ...]``)."""
    return annotation.__name__ if isinstance(annotation, type) else repr(annotation)


def _constraints(metadata: list[Any]) -> dict[str, Any]:
    """The bounds pydantic keeps as annotated-types markers (``Ge(ge=0.0)``, ``Le(le=4.0)``)."""
    found: dict[str, Any] = {}
    for m in metadata:
        if dataclasses.is_dataclass(m):
            found.update({f.name: getattr(m, f.name) for f in dataclasses.fields(m)})
    return {k: v for k, v in found.items() if v is not None}
