"""Simulated studies: batches of headless trials on all cores, and the paper's within-subject
design run from one seed with simulated participants."""
