"""Small helpers several rule tests share."""

from avalint.codec import layout as L
from avalint.diagnostics import Severity
from avalint.engine import check_bytes


def errors(data):
    """(code, pointer) of every error-severity finding under the default rules."""
    return {(d.code, d.pointer) for d in check_bytes(data) if d.severity is Severity.ERROR}


def with_attribute(model, patch, name, value):
    """``model`` with one material attribute (R7 name) of one patch set, in place."""
    model.patches.attributes[patch, L.ATTRIBUTE_INDEX[name]] = value
    return model
