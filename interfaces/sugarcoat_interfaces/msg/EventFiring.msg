# One firing of one event, on /_sugar/<system>/events (and .../hosted_events from components).
string system
string host
string event
# the node that ran it (the Monitor's or the hosting component's)
string owner
# wall-clock time of the firing, seconds since the epoch
float64 time
bool ok
# the trace record as JSON (event, time, owner, latency, values, actions, ok), at most 16 KiB;
# values too large are replaced by a truncation marker
string record_json
