-- wrk script for bench/serve_bench.sh: each connection asks for the tile paths of the file
-- $PATHS (one a line) in turn, starting at its own offset, so many tiles are in flight at once
-- and the same tile is asked for by several connections.
local paths = {}
for line in io.lines(os.getenv("PATHS")) do paths[#paths + 1] = line end
local threads = 0
setup = function(thread)
  thread:set("offset", threads * 7919)
  threads = threads + 1
end
local i = 0
request = function()
  i = i + 1
  return wrk.format("GET", paths[((i + offset) % #paths) + 1])
end
