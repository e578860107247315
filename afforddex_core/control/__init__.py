"""Joint-level control models used by the mock drivers and the dispatcher."""
