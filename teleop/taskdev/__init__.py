"""Writing a task: ``vtb tasks`` (list, new, check), the template and the conformance check.

The check (:func:`teleop.taskdev.conformance.check_task`) runs episodes, so it sits above
``teleop.tasks`` and ``teleop.session``; the task API itself is :mod:`teleop.tasks.api`.
"""
