"""Scripts that regenerate the tables in README.md and docs/ from real runs (never typed by hand)."""
