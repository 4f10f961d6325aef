"""Simulated B-mode images, coupling, templates and the mutual-information reward."""
