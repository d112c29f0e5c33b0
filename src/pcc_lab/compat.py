"""std_srvs/Trigger for the nodes and tests: the real type from python3-std-srvs where installed, else a
minimal built-in type with the same name, md5sum and wire format (Debian packages std_srvs' messages for
C++ only in some releases). Clients and servers both work with either."""
try:
    from std_srvs.srv import Trigger, TriggerRequest, TriggerResponse  # noqa: F401
except ImportError:  # python3-std-srvs is not installed
    import struct

    import genpy

    class TriggerRequest(genpy.Message):
        _md5sum = "d41d8cd98f00b204e9800998ecf8427e"
        _type = "std_srvs/TriggerRequest"
        _has_header = False
        _full_text = ""
        __slots__ = []
        _slot_types = []

        def serialize(self, buff):
            pass

        def deserialize(self, data):
            return self

    class TriggerResponse(genpy.Message):
        _md5sum = "937c9679a518e3a18d831e57125ea522"
        _type = "std_srvs/TriggerResponse"
        _has_header = False
        _full_text = "bool success\nstring message\n"
        __slots__ = ["success", "message"]
        _slot_types = ["bool", "string"]

        def __init__(self, *args, **kwds):
            super().__init__(*args, **kwds)
            self.success = bool(getattr(self, "success", None) or False)
            self.message = getattr(self, "message", None) or ""

        def serialize(self, buff):
            m = self.message.encode("utf-8")
            buff.write(struct.pack("<BI", int(bool(self.success)), len(m)) + m)

        def deserialize(self, data):
            self.success = bool(data[0])
            (n,) = struct.unpack("<I", data[1:5])
            self.message = data[5:5 + n].decode("utf-8", "replace")
            return self

    class Trigger(object):
        _type = "std_srvs/Trigger"
        _md5sum = "937c9679a518e3a18d831e57125ea522"
        _request_class = TriggerRequest
        _response_class = TriggerResponse
