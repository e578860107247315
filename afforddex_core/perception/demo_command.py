"""The demo's command: what the person in the demo bag asks (its own module, so that the CLI reads it cheaply)."""

DEMO_COMMAND = "pick up the mug by its handle"
