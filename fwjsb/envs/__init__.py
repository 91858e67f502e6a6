"""Environments for learned policies on fwjsb's flights (the optional extra `pip install fwjsb[gym]`)."""
