# expect: is not allowed
name: !!python/object/apply:os.system ["echo pwned"]
