"""The config's validation errors as one line each: the key, what is wrong, the closest allowed
key for a misspelt one (:func:`format_error`, used by :func:`pneulaunch.config.parse_config`)."""

from __future__ import annotations

import difflib
import re

from pydantic import BaseModel, ValidationError


def format_error(error: ValidationError, root: type[BaseModel]) -> str:
    """The most telling error of a pydantic ValidationError of the config model ``root`` as one
    line: ``key: message``.

    An unknown key comes first (a misspelt key also leaves the right one missing), and names the
    closest allowed key.
    """
    errors = error.errors()
    first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    location = ".".join(str(part) for part in first["loc"] if not isinstance(part, int))
    message = first["msg"].removeprefix("Value error, ")
    kind = first["type"]
    if kind == "extra_forbidden":
        message = "unknown key"
        section, _, key = location.rpartition(".")
        model = _section_model(section, root)
        if model is not None:
            allowed = list(model.model_fields)
            close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
            if close:
                message += f" (did you mean {close[0]!r}?"
                message += f" allowed: {', '.join(allowed)})"
            else:
                message += f" (allowed: {', '.join(allowed)})"
    elif kind == "missing":
        message = "required key is missing"
    elif kind == "literal_error":
        message = message.replace("Input should be", "must be")
    if re.match(r"^[a-z_.]+: ", message):  # a model validator that names its own key
        return f"{location}.{message}" if location else message
    if not location:
        return message
    return f"{location}: {message}"


def _section_model(section: str, root: type[BaseModel]) -> type[BaseModel] | None:
    if not section:
        return root
    field = root.model_fields.get(section)
    annotation = getattr(field, "annotation", None)
    return annotation if isinstance(annotation, type) and issubclass(annotation, BaseModel) else None
