"""Flights in the Rerun viewer: the panels and blueprints (panels.py), one flight's entities logged a piece at a time
(flight_log.py), finished flights into .rrd files (files.py), and flights streamed while they fly (live.py)."""
