"""Small shared helpers (timing, JSON output)."""
