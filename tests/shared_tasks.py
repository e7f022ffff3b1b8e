"""The tasks the tests share: each scene's task built once per test session (a TaskCache)."""

from pregrasp.tasks import TaskCache

TASKS = TaskCache()


def scene(name):
    """A scene loaded with the session's robots (a robot's derived data, e.g. its pushing contact,
    is computed once per session)."""
    from pregrasp.scene import load_scene

    return load_scene(name, TASKS.robots)
