-- wrk script: POST the figure in LOAD_BODY (a sketch JSON file) to the URL
-- wrk is given, as the web app does. wrk reports every answer but 2xx/3xx.
local body_file = os.getenv("LOAD_BODY")
local f = assert(io.open(body_file, "rb"), "cannot read LOAD_BODY " .. tostring(body_file))
wrk.method = "POST"
wrk.body = f:read("*a")
f:close()
wrk.headers["Content-Type"] = "application/json"

