"""Selection of rheology classes by name."""


class Selectable:
    """Mixin: a subclass declared with ``name="..."`` can be selected by that string.

    Each interface class that uses it defines its own ``registry = {}``.

    Examples
    --------
    >>> class Law(Selectable):
    ...     registry = {}
    >>> class Sticky(Law, name="sticky"):
    ...     pass
    >>> Law.registry["sticky"] is Sticky, Sticky.name
    (True, 'sticky')
    """

    registry = {}

    def __init_subclass__(cls, *, name=None, **kwargs):
        super().__init_subclass__(**kwargs)
        if name is not None:
            cls.registry[name] = cls
            cls.name = name
