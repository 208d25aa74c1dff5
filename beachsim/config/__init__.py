"""Configuration: key declarations, value checks, option lists and accuracy levels (the bottom layer)."""
