"""Flights in the Rerun viewer: the panels and blueprints (panels.py), one flight's entities logged a piece at a time
(flight_log.py), finished flights into .rrd files (files.py), and flights streamed while they fly (live.py)."""

SPEEDS = (0.01, 1000.0)  # a streamed flight's pace, x real time (--speed, live.check_speed)
