# Hardware abstraction: CAN (SocketCAN and in-process backends), clock, real-time set-up.
