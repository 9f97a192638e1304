# docker compose up --build  ->  console on http://localhost:8000, 3D view on http://localhost:8080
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
volumes:
  esdf-cache:
