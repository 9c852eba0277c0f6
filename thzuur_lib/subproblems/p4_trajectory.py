"""Placeholder: being written."""


def solve_p4(design, params, ue, objective="msee", **options):
    raise NotImplementedError("solve_p4 is being written")
