# Rough terrain at the schema's defaults (pipeline/config/schema/analysis.py, TerrainConf; docs/terrain.md).
{}
