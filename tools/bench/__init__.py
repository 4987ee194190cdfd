"""The throughput benchmark: ``bench`` (particle-steps per second of the fluid step, memory per
particle, a per-kernel profile; ``make bench``) and ``cpu_reference/rates_loop.c``, the
hand-written C loop of the block case's interaction that ``bench --c-reference`` compiles and
times beside the CPU rows.
"""
