# expect: YAML syntax error
name: !!python/object/apply:os.system ["echo pwned"]
