"""Observers: writers and other callables that the integrator calls every ``every`` steps.

``system.observers.add(writer, every=100)`` registers ``writer`` (a callable taking the system,
with a ``name``); ``system.integrator.run`` stops the engine at each multiple of ``every`` and
calls it (also at the start of a run when the current step is a multiple and the observer has
not seen it yet). Its time and calls appear in ``system.timings()`` and
``system.call_counts()`` under its name, like the engine's effects: an observer that is not
added is never called and costs nothing.
"""

import numbers
import time


class ObserverList:
    def __init__(self, system):
        self._system = system
        self._entries = []  # [observer, every, last step seen]
        self._seconds = {}
        self._calls = {}

    def add(self, observer, every):
        """Calls ``observer(system)`` every ``every`` steps; returns the observer."""
        if not callable(observer):
            raise ValueError(f"observers.add: observer = {observer!r} is not allowed; allowed: a callable(system)")
        if isinstance(every, bool) or not isinstance(every, numbers.Integral) or every < 1:
            raise ValueError(f"observers.add: every = {every!r} is not allowed; allowed: an integer >= 1")
        name = getattr(observer, "name", type(observer).__name__)
        if any(getattr(o, "name", type(o).__name__) == name for o, _, _ in self._entries):
            raise ValueError(f"observers.add: an observer named {name!r} is already added; give it another name")
        self._entries.append([observer, int(every), None])
        return observer

    def remove(self, observer):
        self._entries = [e for e in self._entries if e[0] is not observer]

    def __iter__(self):
        return iter([e[0] for e in self._entries])

    def __len__(self):
        return len(self._entries)

    def steps_to_next(self, step):
        """Steps from ``step`` to the next step at which an observer is due (None: none)."""
        if not self._entries:
            return None
        return min(every - step % every if step % every else every for _, every, _ in self._entries)

    def notify(self, force=False, exclude=(), errors=None):
        """Calls the observers due at the current step (every one with ``force``, e.g. at the
        end of a run that stopped early), at most once per step each, except those in
        ``exclude``. ``errors``: a list that collects (name, exception) of observers that fail
        instead of raising (the record of a failed run is written as far as it can be)."""
        step = self._system.step
        for entry in self._entries:
            observer, every, last = entry
            if last == step or not (force or step % every == 0) or any(observer is e for e in exclude):
                continue
            name = getattr(observer, "name", type(observer).__name__)
            start = time.perf_counter()
            if errors is None:
                observer(self._system)
            else:
                try:
                    observer(self._system)
                except Exception as error:  # noqa: BLE001 - collected for the failure report
                    errors.append((name, error))
            self._seconds[name] = self._seconds.get(name, 0.0) + time.perf_counter() - start
            self._calls[name] = self._calls.get(name, 0) + 1
            entry[2] = step

    def close(self):
        """Closes every observer that has a ``close`` method (files)."""
        for observer in self:
            close = getattr(observer, "close", None)
            if close is not None:
                close()

    def timings(self, steps):
        return {name: seconds / max(steps, 1) for name, seconds in self._seconds.items()}

    def call_counts(self):
        return dict(self._calls)

    def reset_timings(self):
        self._seconds.clear()
        self._calls.clear()
