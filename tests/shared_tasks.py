"""The tasks the tests share: each scene's task built once per test session (a TaskCache)."""

from pregrasp.tasks import TaskCache

TASKS = TaskCache()
