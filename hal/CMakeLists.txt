# Capture hardware abstraction (V4L2, libcamera, recorded frames): issue 5.
# Nothing is built here yet; the recorded-frame reader the host tools use
# lives in the core (eigentrack/y4m.hpp) so that the HAL can wrap it.
