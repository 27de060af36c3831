"""Software in the loop: the plant, the runner and the reports (see sil/README.md)."""
