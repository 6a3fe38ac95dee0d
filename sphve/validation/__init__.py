"""Analytic references and the validation cases of `sphve validate`."""
