"""A plugin module that raises when imported (``tests.teleop.plugins.raising_plugin:Task``)."""

raise RuntimeError("the plugin's own bug")
