# hapticchat configuration: every setting, with its default.
# A user file (--config FILE, or $XDG_CONFIG_HOME/hapticchat/config.yaml) overrides these key by
# key; `hapticchat config show` prints the merged result, `hapticchat config check FILE` checks one.

# The toucher's monitor: size of the displayed area (the paper's Dell: 380 x 300 mm, 1280 x 1024).
screen:
  # Width of the displayed area in millimetres.
  width_mm: 380.0
  # Height of the displayed area in millimetres.
  height_mm: 300.0
  # Horizontal resolution in pixels.
  width_px: 1280
  # Vertical resolution in pixels.
  height_px: 1024

# The webcam clipped on top of the monitor, looking down along the screen.
touch_camera:
  # Device index (0 = first webcam), a video file path, or a URL cv2.VideoCapture understands.
  device: 0
  # Capture width in pixels.
  width_px: 1280
  # Capture height in pixels.
  height_px: 720
  # Requested frame rate.
  fps: 30
  # The paper fixes focus by hand: auto-focus must stay off or the border drifts.
  auto_focus: false
  # Manual focus value (backend units); null leaves the camera's own value.
  focus: 0.0
  # Brightness (backend units); null leaves the camera's own value.
  brightness: null
  # Contrast (backend units); null leaves the camera's own value.
  contrast: null
  # Saturation (backend units); null leaves the camera's own value.
  saturation: null
  # Auto-exposure changes the finger's colour mid-touch: keep it off.
  auto_exposure: false
  # Manual exposure (backend units); null leaves the camera's own value.
  exposure: null
  # Auto white balance shifts the finger colour standard: keep it off.
  auto_white_balance: false
  # White balance temperature in kelvin; null leaves the camera's own value.
  white_balance_k: 4600

# Finger segmentation and touch location (defaults are the paper's §3.3 values).
tracker:
  # "best" is the improved tracker (calibrated into a folder of captures); "paper" is the
  # paper's method exactly (calibrated into a YAML file), kept for comparison.
  method: best
  # A pixel is finger when its red channel is within this of the colour standard (paper: 50).
  red_threshold: 50
  # Green tolerance (paper: 70).
  green_threshold: 70
  # Blue tolerance (paper: 70).
  blue_threshold: 70
  # Hue tolerance in OpenCV hue units 0..179, with wrap-around (paper: 25).
  hue_threshold: 25
  # Points averaged per group when finding the finger edges on the border (paper: 10).
  coarse_group_px: 10
  # Points per group when refining each edge (paper: 3).
  fine_group_px: 3
  # Width of the interval around each coarse edge searched by the refinement (paper: 30).
  refine_window_px: 30
  # Border segments narrower than this are not a finger.
  min_finger_width_px: 8
  # Border segments wider than this are not a finger (e.g. the dark screen edge to edge; ours).
  max_finger_width_px: 240
  # Both edges must step the border row's red channel by at least this much between adjacent
  # groups (0..255): an empty border row has no such steps (ours).
  min_edge_step: 6
  # A finger must reach this many rows below the border, the first one the continuity test sees
  # (rows 1-3 are colour-only): shorter is background matching at the border (ours).
  min_finger_rows: 4
  # Continuity filter (§3.3.3): a row must sit on the previous one to count.
  continuity_filter: true
  # Share of a row's span that must lie directly below finger pixels of the previous row (paper: 2/3).
  continuity_ratio: 0.6666666666666666
  # Rows below the border that use the colour test alone (paper: 3).
  colour_only_rows: 3
  # Shape filter (§3.3.3): a sudden widening (mirror finger, similar background) ends the finger.
  shape_filter: true
  # Largest allowed growth of the finger width from one row to the next, as a ratio.
  shape_max_growth: 1.5

# Body regions on the remote video (the paper's §4.3.1, Vitruvian proportions).
body:
  # The frame is downscaled to this width before the full-frame Haar search (speed).
  detect_width_px: 320
  # Haar cascade scale step between pyramid levels of the full-frame search.
  scale_factor: 1.2
  # Haar cascade neighbour count needed to keep a detection.
  min_neighbors: 5
  # Smallest face searched, in pixels of the downscaled frame (the cascade's window is 24).
  min_face_px: 36
  # A detection needs this share of the strongest detection's neighbour count to be plausible.
  min_support: 0.5
  # While a face is tracked, search only around it (fast); the full frame when it is lost.
  roi_search: true
  # Margin around the tracked face searched, in face lengths on each side.
  roi_margin_faces: 0.6
  # The tracked face is scaled to this size in pixels for the search around it.
  roi_face_px: 48
  # Haar scale step of the search around the tracked face (finer: steadier box size).
  roi_scale_factor: 1.08
  # Face length (hairline to chin) in detected box heights (paper: the box is the face, 1.0).
  face_length_boxes: 1.0
  # Shoulder width in face lengths (paper: 2.5, the Vitruvian proportions).
  shoulder_width_faces: 2.5
  # Boxes per row: the shoulder width split into squares (paper: 5).
  columns: 5
  # Rows of boxes below the shoulder line (ids 1..rows*columns, row-major).
  rows: 2
  # Gap between the chin and the shoulder line, in face lengths.
  neck_gap_faces: 0.25
  # The remote video is shown mirrored (selfie view): swaps which body side a box is on.
  mirrored: false
  # Smoothing of the tracked face box (0 = none, closer to 1 = steadier but slower to follow).
  smoothing: 0.5
  # A lost face is held this long (milliseconds) before the layout is dropped.
  hold_ms: 500
  # A face moving more than this many face lengths between detections is rejected as implausible.
  max_jump_faces: 1.0
  # A face whose size changes by more than this factor between detections is rejected.
  max_scale_change: 1.5

# The wearer's haptic jacket.
jacket:
  # Serial URL or device path (/dev/ttyACM0, loop://, socket://host:port, rfc2217://...),
  # "auto" (find the board by USB id), "emulator" (the built-in Python jacket) or "none".
  port: emulator
  # Serial baud rate; the firmware speaks 115200.
  baud: 115200
  # Motor layout: which motors each body box runs (relative to the project folder or absolute).
  layout: configs/jackets/vest-10.yaml
  # Wearer's cap on intensity, 0.0..1.0 of full power, applied before anything is sent.
  max_intensity: 1.0
  # Wearer's cap on one activation's lease in milliseconds; longer touches are renewed.
  max_lease_ms: 1000
  # Wearer's cap on motors running at once.
  max_motors: 4
  # The firmware stops every motor when no frame arrives for this long.
  link_watchdog_ms: 500
  # How long to wait for the board's HELLO after opening the port (an Uno resets on open).
  hello_timeout_ms: 3000
  # Time to wait for an ACK before retransmitting a command.
  ack_timeout_ms: 20
  # Transmissions of one command before it is reported failed.
  retries: 3
  # Spread a touch between neighbouring motors by its position in the box (Tactile Brush).
  smooth_rendering: true

# The call: signaling, WebRTC media and the wearer's consent.
call:
  # WebSocket URL of the signaling server (`hapticchat signal` serves one).
  signal_url: ws://127.0.0.1:8765/ws
  # Room to join; a room holds exactly two peers.
  room: demo
  # Room token from `hapticchat signal token ROOM` (empty for a server in --open mode).
  token: ""
  # STUN/TURN URLs; empty keeps ICE on host candidates (LAN or loopback) and asks no server.
  ice_servers: []
  # Video width sent to the peer in pixels (software VP8 costs ~7 ms per 640x480 frame).
  video_width_px: 640
  # Video height sent to the peer in pixels.
  video_height_px: 480
  # Video frame rate sent to the peer.
  video_fps: 30
  # Incoming touches: "ask" the wearer once per call, "always" accept, or "never".
  haptics_accept: ask
  # Incoming haptics messages accepted per second; the rest are counted and dropped.
  haptics_max_rate_hz: 60.0
  # Messages accepted at once before the rate applies.
  haptics_burst: 20
  # Lease the toucher asks for each touch sample; the jacket stops by itself when it runs out.
  touch_lease_ms: 300
  # A held touch is sent again this often, renewing its lease.
  touch_renew_ms: 100
  # The wearer stops the jacket when a held touch is not renewed for this long.
  touch_watchdog_ms: 300
  # Pause before joining the room again after a call ended.
  rejoin_delay_ms: 200
  # The signaling server's token secret (created, mode 0600, when missing).
  signal_secret_file: ~/.config/hapticchat/signal-secret
  # Lifetime of a token made by `hapticchat signal token ROOM`, in seconds.
  token_ttl_s: 86400
  # The server pings each peer this often and drops one that does not answer.
  signal_heartbeat_s: 10.0
  # The server drops a peer that sends nothing for this long (clients ping at a third of it).
  signal_idle_timeout_s: 60.0

# The local web UI (served on loopback, opened in your browser).
ui:
  # Address the UI listens on; keep it on loopback.
  host: 127.0.0.1
  # Port of the UI; 0 picks a free one.
  port: 8080
  # Open the page in the default browser when the UI starts.
  open_browser: true
