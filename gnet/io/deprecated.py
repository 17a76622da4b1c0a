"""Old names of :mod:`gnet.io`, kept for one release: each call warns with a
``DeprecationWarning`` that names the new one, then does what the new one does."""

from __future__ import annotations

import functools
import warnings


def alias(new, old_name: str):
    """A function named ``old_name`` that warns and calls ``new``."""
    @functools.wraps(new)
    def old(*args, **kwargs):
        warnings.warn(f"{old_name} is deprecated; use {new.__module__}.{new.__name__}",
                      DeprecationWarning, stacklevel=2)
        return new(*args, **kwargs)

    old.__name__ = old.__qualname__ = old_name
    old.__doc__ = f"Deprecated: use :func:`{new.__module__}.{new.__name__}`."
    return old


def renamed_keywords(**renames):
    """Decorator: the keyword arguments ``old=new`` of ``renames`` are accepted under
    their old names, with a ``DeprecationWarning`` naming the new one."""
    def wrap(func):
        @functools.wraps(func)
        def inner(*args, **kwargs):
            for old, new in renames.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(f"{func.__name__}: give {new}= only ({old}= is its "
                                        "deprecated name)")
                    warnings.warn(f"{func.__name__}({old}=...) is deprecated; use {new}=",
                                  DeprecationWarning, stacklevel=2)
                    kwargs[new] = kwargs.pop(old)
            return func(*args, **kwargs)

        return inner

    return wrap
