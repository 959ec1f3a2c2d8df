-- wrk script: POST the figure in LOAD_BODY (a sketch JSON file) to the URL
-- wrk is given, as the web app does. With LOAD_STOP_AFTER set, each thread
-- stops after that many answers (a fixed number of requests, for the
-- memory check); every answer but 200 is counted and reported.
local body_file = os.getenv("LOAD_BODY")
local f = assert(io.open(body_file, "rb"), "cannot read LOAD_BODY " .. tostring(body_file))
wrk.method = "POST"
wrk.body = f:read("*a")
f:close()
wrk.headers["Content-Type"] = "application/json"

local stop_after = tonumber(os.getenv("LOAD_STOP_AFTER") or "0")
local answers = 0
local bad = 0

function response(status, headers, body)
  answers = answers + 1
  if status ~= 200 then bad = bad + 1 end
  if stop_after > 0 and answers >= stop_after then wrk.thread:stop() end
end
