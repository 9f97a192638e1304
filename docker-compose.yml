# docker compose up --build  ->  console on http://localhost:8000, 3D view on http://localhost:8080
# docker compose --profile ray up --build  ->  a Ray head, RAY_WORKERS workers and one evaluation campaign
#   (vlmppi eval --executor ray) written to ./results; run it again to fly only the missing flights
services:
  console:
    build: .
    image: vlmppi:latest
    ports:
      - "127.0.0.1:8000:8000"
      - "127.0.0.1:8080:8080"
    environment:
      # control calls need this bearer token (the page asks for it once); without it clients only watch
      VLMPPI_TOKEN: ${VLMPPI_TOKEN:-}
      # selector keys stay on the server; they never reach the browser
      GEMINI_API_KEY: ${GEMINI_API_KEY:-}
      OPENAI_API_KEY: ${OPENAI_API_KEY:-}
      VLMPPI_GROUNDING__SELECTOR: ${VLMPPI_GROUNDING__SELECTOR:-offline}
      VLMPPI_GROUNDING__OPENAI__BASE_URL: ${VLMPPI_GROUNDING__OPENAI__BASE_URL:-https://api.openai.com/v1}
      VLMPPI_GROUNDING__OPENAI__MODEL: ${VLMPPI_GROUNDING__OPENAI__MODEL:-gpt-4o-mini}
    volumes:
      - esdf-cache:/cache
      - ./runs:/runs  # flight records: `vlmppi runs` and `vlmppi replay` read them on the host
    # SIGTERM closes the current flight's record and exits within seconds
    stop_grace_period: 15s
    restart: unless-stopped

  # --- evaluation campaigns on Ray (profile "ray") ---------------------------------------------------
  ray-head:
    profiles: ["ray"]
    build:
      context: .
      args:
        EXTRAS: "[ray]"
    image: vlmppi-ray:latest
    command: ["ray", "start", "--head", "--port=6379", "--num-cpus=${RAY_HEAD_CPUS:-1}", "--block",
              "--include-dashboard=false"]
    environment: &ray-env
      OMP_NUM_THREADS: "1"
      MKL_NUM_THREADS: "1"
      XDG_CACHE_HOME: /cache
    shm_size: 2gb  # Ray's object store lives in /dev/shm
    volumes:
      - esdf-cache:/cache
  ray-worker:
    profiles: ["ray"]
    image: vlmppi-ray:latest
    depends_on: [ray-head]
    command: ["ray", "start", "--address=ray-head:6379", "--num-cpus=${RAY_WORKER_CPUS:-2}", "--block"]
    environment: *ray-env
    shm_size: 2gb
    deploy:
      replicas: ${RAY_WORKERS:-2}
    volumes:
      - esdf-cache:/cache
  campaign:
    profiles: ["ray"]
    image: vlmppi-ray:latest
    depends_on: [ray-head, ray-worker]
    environment: *ray-env
    # the suite, scene and trials of the campaign; the campaign folder (./results/flights) makes it resumable
    command: ["sh", "-c", "sleep 5 && vlmppi eval --executor ray --address ray-head:6379 --no-record
              --suite ${SUITE:-all} --scene ${SCENE:-apartment} --trials ${TRIALS:-5} --out /results"]
    volumes:
      - esdf-cache:/cache
      - ./results:/results
volumes:
  esdf-cache:
