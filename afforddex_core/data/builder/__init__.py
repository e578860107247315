"""The dataset build: plan, resumable store, runner, statistics."""
