"""Exceptions of the numeric core."""

from kartcli.errors import InputError


class ParameterError(ValueError):
    """A kart parameter is outside the range the model is defined for.

    Attributes
    ----------
    key : str
        The parameter as its raiser names it: the model's symbol (``"m"``) when
        raised by :mod:`kartcli.dynamics`, the kart-file key (``"mass"``) when raised
        by :mod:`kartcli.inputs`, which translates the model's.
    rule : str
        What the value must satisfy, e.g. ``"must be greater than zero"``.
    """

    def __init__(self, key: str, rule: str) -> None:
        super().__init__(f"{key} {rule}")
        self.key = key
        self.rule = rule


class OperatingPointError(InputError):
    """A figure that depends on where on its handling line it is taken was asked for
    without that point (docs/model.md, "Differentials").

    An :class:`kartcli.errors.InputError` (a ValueError), so that a command that does
    not name the option itself still reports it in one line with exit status 2.

    Attributes
    ----------
    needs : tuple of str
        Operating variables any one of which would place the point, e.g.
        ``("lateral_acceleration", "radius")``.
    """

    def __init__(self, figure: str, why: str, needs: tuple[str, ...]) -> None:
        super().__init__(f"{figure} {why} needs {' or '.join(needs)}")
        self.needs = needs
