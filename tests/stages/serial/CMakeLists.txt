# tests of stages/serial
