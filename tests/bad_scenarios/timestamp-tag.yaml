# expect: tag '!!timestamp' is not allowed
name: tag
description: !!timestamp 2020-13-45
path: {type: circle}
