# The state of one running system part (one launcher), latched on /_sugar/<system>/state.
# Published on every change and at least once a second (the launcher's heartbeat).
string system
# the host part this launcher runs (one system may run on several hosts)
string host
# the system file (empty for a Python-API launcher)
string file
# threads | processes
string mode
# wall-clock times, seconds since the epoch
float64 start_time
float64 stamp
# increases with every publication of this launcher
uint64 seq
# the launcher's process id
int32 pid
# starting | running | stopping
string phase
ComponentRuntime[] components
# the events this launcher runs or hosts (names)
string[] events
# firings seen so far (also those dropped from the history)
uint64 firings
