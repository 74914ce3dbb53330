# CAN message set, codec, end-to-end protection, DBC generation (see protocols/sdd.md).
