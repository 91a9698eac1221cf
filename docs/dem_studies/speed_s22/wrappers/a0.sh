#!/bin/bash
MICROPLAST_DEM_AHEAD=0 exec /tmp/s22/bench_ahead "$@"
