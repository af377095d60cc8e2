classes = ()


def register():
    pass


def unregister():
    pass
