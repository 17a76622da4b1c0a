"""Deprecated names kept for one release: a renamed function, a renamed keyword.

Each old name still works and emits a ``DeprecationWarning`` that names its replacement,
so that a caller learns the new name from the warning alone.
"""

from __future__ import annotations

import functools
import warnings


def renamed_function(fn, old: str):
    """``fn`` under its previous name ``old``: calls ``fn`` after a DeprecationWarning
    naming ``<module>.<fn name>``."""
    new = f"{fn.__module__}.{fn.__name__}"
    old_full = f"{fn.__module__}.{old}"

    @functools.wraps(fn)
    def alias(*args, **kwargs):
        warnings.warn(f"{old_full} is deprecated; use {new}", DeprecationWarning, stacklevel=2)
        return fn(*args, **kwargs)

    alias.__name__ = alias.__qualname__ = old
    alias.__doc__ = f"Deprecated alias of :func:`{new}`, kept for one release."
    return alias


def renamed_keywords(**renames):
    """Decorator: each keyword ``old=new`` of ``renames`` is accepted under its old name,
    after a DeprecationWarning naming the new one; giving both is a TypeError."""
    def deco(fn):
        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            for old, new in renames.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(f"{fn.__name__}(): give {new}= only ({old}= is its "
                                        "deprecated name)")
                    warnings.warn(f"{fn.__name__}(): the keyword {old}= is deprecated; use "
                                  f"{new}=", DeprecationWarning, stacklevel=2)
                    kwargs[new] = kwargs.pop(old)
            return fn(*args, **kwargs)
        return wrapper
    return deco
