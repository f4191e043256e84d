"""`shared.lazy.cached_property`: computed once per instance, then an ordinary attribute."""

from shared.lazy import cached_property


class Facts:
    def __init__(self, x):
        self.x = x
        self.computed = 0

    @cached_property
    def square(self):
        """x squared."""
        self.computed += 1
        return self.x * self.x


def test_computed_once_per_instance_then_read_from_the_instance():
    a, b = Facts(3), Facts(4)
    assert (a.square, a.square, b.square) == (9, 9, 16)
    assert (a.computed, b.computed) == (1, 1)
    assert a.__dict__["square"] == 9  # found there from now on, without the descriptor
    a.x = 5
    assert a.square == 9  # cached: a fresh instance is a fresh cache


def test_the_class_attribute_is_the_descriptor_with_the_docstring():
    assert isinstance(Facts.square, cached_property)
    assert Facts.square.__doc__ == "x squared."
    assert Facts.square.attrname == "square"


def test_an_exception_caches_nothing():
    class Flaky:
        calls = 0

        @cached_property
        def value(self):
            Flaky.calls += 1
            if Flaky.calls == 1:
                raise RuntimeError("not yet")
            return 42

    f = Flaky()
    try:
        f.value
    except RuntimeError:
        pass
    assert "value" not in f.__dict__ and f.value == 42 and Flaky.calls == 2
