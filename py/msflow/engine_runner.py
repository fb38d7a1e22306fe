"""A :yref:`PyRunner` whose attributes come from :data:`msflow.engine_attributes.ATTRIBUTES`: each is declared
there once (default, unit, check, docstring), read and set like a YADE engine's, and checked when set."""
from yade.wrapper import PyRunner

from . import engine_attributes as spec

#: Attributes the engine reads at each update: setting them needs no rebuild of the core.
LIVE = ("verbose", "lumpedBelow", "undrainedAbove", "every", "servoLimit", "threads", "overlap")


class AttributedRunner(PyRunner):
    """The table's attributes on a PyRunner; setting one that shapes the core marks it stale (``_stale``: the
    engine rebuilds the core at its next update, keeping the pressures), setting ``every`` asks for a new
    interval (``_every`` None)."""

    def __init__(self, kwargs, **runner):
        values = {name: (list(d[0]) if isinstance(d[0], list) else d[0]) for name, d in spec.ATTRIBUTES.items()}
        for name in list(kwargs):
            if name in spec.ATTRIBUTES:
                values[name] = spec.ATTRIBUTES[name][2](name, kwargs.pop(name))
        PyRunner.__init__(self, **runner, **kwargs)
        self.__dict__["_values"] = values

    def __getattr__(self, name):
        values = self.__dict__.get("_values")
        if values is not None and name in values:
            return values[name]
        raise AttributeError(name)

    def __setattr__(self, name, value):
        if name in spec.ATTRIBUTES:
            self._values[name] = spec.ATTRIBUTES[name][2](name, value)
            if name not in LIVE:
                self.__dict__["_stale"] = True  # rebuilt at the next update, keeping the pressures
            if name == "every":
                self.__dict__["_every"] = None
        else:
            PyRunner.__setattr__(self, name, value)
