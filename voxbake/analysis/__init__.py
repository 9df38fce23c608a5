"""Measurements of baked fields: power spectra, slopes, histograms."""
