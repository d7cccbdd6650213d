"""Exceptions of the numeric core."""


class ParameterError(ValueError):
    """A kart parameter is outside the range the model is defined for.

    Attributes
    ----------
    key : str
        The parameter's name as a kart-file key, e.g. ``"mass"``.
    rule : str
        What the value must satisfy, e.g. ``"must be greater than zero"``.
    """

    def __init__(self, key: str, rule: str) -> None:
        super().__init__(f"{key} {rule}")
        self.key = key
        self.rule = rule
