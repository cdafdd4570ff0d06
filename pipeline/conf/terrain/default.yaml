# Rough terrain at the schema's defaults (pipeline/config/schema.py, TerrainConf; docs/terrain.md).
{}
