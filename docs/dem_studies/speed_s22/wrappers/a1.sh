#!/bin/bash
MICROPLAST_DEM_AHEAD=1 exec /tmp/s22/bench_ahead "$@"
