"""Registries that classes join by declaring themselves (controllers by ``kind``, transcriptions by
``name``): the readers and the command line loop over them, so an extension is one subclass."""


def register(registry, key, cls, what):
    """Put ``cls`` in ``registry`` under ``key``; a different class under the same key is refused
    (the same class defined again, e.g. a module reloaded or a test re-run, replaces itself)."""
    old = registry.get(key)
    if old is not None and (old.__module__, old.__qualname__) != (cls.__module__, cls.__qualname__):
        raise ValueError(f"{what} {key!r} is already defined by {old.__module__}.{old.__qualname__}")
    registry[key] = cls
