"""Component library: the flexible drill string and what attaches to it."""
