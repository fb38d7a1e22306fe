"""Changing ``O.engines`` from inside a DEM step without losing the user's next change.

YADE 2023.02a keeps an assignment to ``O.engines`` made during a step as a pending list and installs it at
the start of the next step; while it is pending, reading ``O.engines`` gives it. An assignment made between
that step and the next (at the prompt after ``O.run(n, True)`` or ``O.step()``) replaces the current list
only, so the next step installs the pending list over it and the user's change is gone without a word.
An engine may therefore change the list from inside a step only when the loop runs on past this step, which
installs the pending list before any user code can run; otherwise it waits for a later step.
"""
from yade import O


def change_is_safe():
    """True outside a step, or inside one that the running loop follows with another (not the last step of
    ``O.run(n)``, not ``O.step()``). An ``O.pause()`` later in the same step is not foreseen."""
    return O.subStep < 0 or (O.running and O.stopAtIter != O.iter + 1)


def replace(engines):
    """``O.engines = engines`` if :func:`change_is_safe`; returns whether it was done."""
    if not change_is_safe():
        return False
    O.engines = engines
    return True


def insert_before(engine, kind):
    """Insert *engine* into ``O.engines`` just before the first engine of class *kind* and return it. A fluid
    engine goes before :yref:`NewtonIntegrator`, as YADE's FlowEngine does, so that its forces are in the step's."""
    engines = list(O.engines)
    engines.insert(next(k for k, e in enumerate(engines) if isinstance(e, kind)), engine)
    O.engines = engines
    return engine


def insert_after(engine, kind):
    """Insert *engine* into ``O.engines`` just after the first engine of class *kind* and return it."""
    engines = list(O.engines)
    engines.insert(next(k for k, e in enumerate(engines) if isinstance(e, kind)) + 1, engine)
    O.engines = engines
    return engine
