# sph-server plus a `sphctl watch` client printing a line per frame and event.
#   docker compose -f docker/compose.yaml up --build
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: sph-server
    command: ["--scene", "dam_break", "--publish-hz", "30"]
    ports:
      - "127.0.0.1:5555:5555"
      - "127.0.0.1:5556:5556"
      - "127.0.0.1:5557:5557"
    stop_signal: SIGTERM
    stop_grace_period: 5s

  watch:
    image: sph-server
    depends_on: [server]
    entrypoint: ["sphctl", "--frames", "tcp://server:5555", "--events", "tcp://server:5556",
                 "--control", "tcp://server:5557", "watch"]
    restart: on-failure
