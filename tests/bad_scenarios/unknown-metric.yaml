# expect: expect.max.cross_track_rms: unknown metric (did you mean cross_track_rms_m?)
name: bad
expect: {max: {cross_track_rms: 1}}
path: {type: circle}
