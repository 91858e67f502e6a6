# expect: controller.guidance_rate_hz: must divide rate_hz
name: bad
rate_hz: 120
controller: {guidance_rate_hz: 50}
path: {type: circle}
