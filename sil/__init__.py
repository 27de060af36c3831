"""Software in the loop: the plant, the runner and the reports (see docs/sil.md)."""
