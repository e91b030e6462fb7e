"""Message classes built from a serialized google.protobuf.FileDescriptorSet (the set a
.vtlog header carries and a live view channel advertises), with descriptor_pool +
message_factory: no protoc, no generated code. One pool per distinct set, cached."""

from collections import namedtuple

Schemas = namedtuple("Schemas", "files error classes")
Schemas.__doc__ = ("files: the set's file names that built; error: None or why the set "
                   "does not build; classes: {full message name: class}")

_CACHE = {}  # descriptor set bytes -> Schemas


def schemas(descriptor_set):
    """The Schemas of one serialized FileDescriptorSet (cached: equal sets share classes)."""
    key = bytes(descriptor_set)
    cached = _CACHE.get(key)
    if cached is None:
        cached = _CACHE[key] = _build(key)
    return cached


def _build(descriptor_set):
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    classes = {}
    files = []
    pool = descriptor_pool.DescriptorPool()
    try:
        fds = descriptor_pb2.FileDescriptorSet.FromString(descriptor_set)
    except Exception:
        return Schemas([], "the descriptor set does not parse as a FileDescriptorSet", {})
    for fdp in fds.file:
        try:
            pool.FindFileByName(fdp.name)
            continue
        except KeyError:
            pass
        try:
            pool.Add(fdp)
            pool.FindFileByName(fdp.name)
        except Exception:
            return Schemas([], f"schema file '{fdp.name}' does not build (missing import or "
                           "bad definition)", {})
        files.append(fdp.name)
    get_class = getattr(message_factory, "GetMessageClass", None)
    factory = None if get_class else message_factory.MessageFactory(pool)

    def add(desc):
        classes[desc.full_name] = get_class(desc) if get_class else factory.GetPrototype(desc)
        for nested in desc.nested_types:
            if not nested.GetOptions().map_entry:
                add(nested)

    for name in files:
        for desc in pool.FindFileByName(name).message_types_by_name.values():
            add(desc)
    return Schemas(files, None, classes)
