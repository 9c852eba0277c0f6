"""Placeholder: being written."""


def solve_p3(design, params, ue, objective="msee", **options):
    raise NotImplementedError("solve_p3 is being written")
