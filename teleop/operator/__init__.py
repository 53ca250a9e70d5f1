"""The one who teleoperates: the scripted operator and its plan, the felt-click judge, the
intervention trigger, shared control under a policy, and the bilateral teleop source."""
